# The sim module (see docs/architecture.md).
