"""Offline planning studies: `companion plan` YAML scenarios, MovingAI
benchmarks, and the paper's Figs. 8-10 and Table 1 reproduced.
May import: `companion.core`, `companion.configfiles`, `companion.reports`.
"""
