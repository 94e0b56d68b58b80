# supervisor: targets are added here as the part grows.
