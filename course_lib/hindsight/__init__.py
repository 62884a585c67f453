"""Hindsight methods from the talk: PCHID and PEHID, with HER baselines (grid world and PointReach)."""
