//! `lathe bench booleans`. OWNER: harness helper — fill in.
