//! Mesh file formats: glTF/GLB, OBJ (+MTL), STL (binary and ASCII).
//!
//! OWNER: io helper — fill in.
