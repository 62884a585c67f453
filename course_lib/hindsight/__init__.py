"""Hindsight methods from the talk: PCHID (and, later, PEHID)."""
