// Placeholder translation unit; the equilibrium engine follows in this session.
