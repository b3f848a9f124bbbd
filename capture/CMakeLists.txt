# The capture module (see docs/architecture.md).
