//! The software z-buffer renderer. OWNER: render helper — fill in.
