%YAML:1.0
---- "ccam0am0"
  -