# The skeleton module (see docs/architecture.md).
