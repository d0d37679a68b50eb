//! VTK XML unstructured grids of lines.
