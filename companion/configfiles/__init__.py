"""YAML files in, validated values out: the one place that reads config,
species and scenario files from disk, resolving every relative path
against the folder of the file that names it.

`loader.load_config(path)` reads a companion config once into a bundle
(`LoadedConfig`: config, species table, signing key, absolute paths);
`reader` parses YAML and species tables, `signing_key` reads the MAVLink 2
secret, `paths` knows the repository's default files, `mapping` is the
key-naming reader for parsed mappings (no I/O).
May import: `companion.core`, `companion.animals`, yaml.
"""
