//! Free-surface detection.

pub(crate) mod marrone2010;
