//! Test tools for the FMUs of this workspace, kept out of the shipped FMU libraries.
