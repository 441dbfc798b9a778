"""A reader of OpenSim's storage format (.sto/.mot, version 1), written from its documented
layout: a name line, `key=value` header lines (version, nRows, nColumns, inDegrees, ...),
`endheader`, a tab-separated label line, then nRows rows of nColumns numbers."""


class StoFormatError(Exception):
    pass


def read_sto(path):
    with open(path) as f:
        lines = f.read().split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines or "=" in lines[0]:
        raise StoFormatError("the first line must be the storage name")
    header, k = {}, 1
    while k < len(lines) and lines[k] != "endheader":
        key, sep, value = lines[k].partition("=")
        if not sep:
            raise StoFormatError(f"header line {k + 1} is not key=value: {lines[k]!r}")
        header[key] = value
        k += 1
    if k == len(lines):
        raise StoFormatError("no endheader line")
    for required in ("version", "nRows", "nColumns", "inDegrees"):
        if required not in header:
            raise StoFormatError(f"header lacks {required}")
    if header["version"] != "1" or header["inDegrees"] not in ("yes", "no"):
        raise StoFormatError("version must be 1 and inDegrees yes or no")
    labels = lines[k + 1].split("\t")
    rows = [[float(v) for v in ln.split("\t")] for ln in lines[k + 2:]]
    if len(labels) != int(header["nColumns"]) or any(len(r) != len(labels) for r in rows):
        raise StoFormatError("the column count does not match nColumns")
    if len(rows) != int(header["nRows"]):
        raise StoFormatError(f"{len(rows)} rows, header says nRows={header['nRows']}")
    return {"name": lines[0], "header": header, "labels": labels, "rows": rows}
