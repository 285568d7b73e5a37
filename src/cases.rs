//! Seeded generated boolean cases shared by the differential tests and `lathe bench booleans`.
//! OWNER: harness helper — fill in.
