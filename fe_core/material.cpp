// Placeholder translation unit; the implementation follows in this session.
#include "fe_core/material.hpp"
