# The carve module (see docs/architecture.md).
