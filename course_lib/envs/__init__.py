"""Environments, each a :class:`gymnasium.Env` passing ``check_env``, with batched forms."""
from .batched import TabularBatchEnv
from .gridworld import BARRIER_MAP, DEFAULT_MAP, GridWorld
from .mountain_car import MountainCar, MountainCarBatch
from .point_reach import PointReach
from .point_routes import PointRoutes, point_routes_step
from .uris import URISBatch, URISTargetFollowing

__all__ = ["GridWorld", "DEFAULT_MAP", "BARRIER_MAP", "MountainCar", "MountainCarBatch", "PointReach", "PointRoutes", "point_routes_step",
           "TabularBatchEnv", "URISBatch", "URISTargetFollowing"]
