"""Tests of the planning studies (companion/studies/): plan scenarios, MovingAI maps and the paper."""
