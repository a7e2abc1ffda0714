"""Tests of the config file readers (companion/configfiles/): YAML in, validated values out."""
