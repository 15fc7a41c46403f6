//! Load-throughput benchmark (placeholder, filled in below).
