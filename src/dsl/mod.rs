//! The `.vf` fixture language. So far: its physical units (the grammar, the
//! checker and the compiler to fixtures come with the language issue).

pub mod units;
