"""Tests of the reports and drawing (companion/reports/): the PNG maps."""
