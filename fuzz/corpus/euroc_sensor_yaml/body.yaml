%YAML:1.0
comment: Asctec Firefly MAV
