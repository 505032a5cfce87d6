"""Built-in case presets, one TOML file each; a preset name is accepted wherever a case path is."""
