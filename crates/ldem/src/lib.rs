//! ldem: the simulator library.
