# The icp module (see docs/architecture.md).
