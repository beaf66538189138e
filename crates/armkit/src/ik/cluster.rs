//! Every distinct solution: restarts and clustering.
