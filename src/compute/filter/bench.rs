//! The filter benchmark (`fluorender bench --suite filters`).
