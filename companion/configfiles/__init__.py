"""YAML files in, validated values out: the one place that reads config,
species and scenario files from disk, resolving every relative path
against the folder of the file that names it.
May import: `companion.core`, `companion.animals`, yaml.
"""
