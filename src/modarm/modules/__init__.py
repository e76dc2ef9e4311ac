"""The module library (first step of the data path): URDF snippets with declared connectors."""
