"""Randomized scenario families (a family YAML -> seeded SITL scenario mappings)
and, later, the sweep runner that flies them.

May import companion.core, companion.animals, companion.configfiles and
sim.scenario; nothing here flies or reads a clock."""
