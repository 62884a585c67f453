"""Environments, each a :class:`gymnasium.Env` passing ``check_env``, with batched forms.

Every batch is a :class:`~course_lib.envs.batched.BatchEnv` (Gymnasium's vector conventions).
"""
from .batched import BatchEnv, TabularBatchEnv
from .gridworld import BARRIER_MAP, DEFAULT_MAP, GridWorld
from .gym_vector import GymVectorBatch
from .mountain_car import MountainCar, MountainCarBatch
from .point_reach import PointReach, point_reach_step
from .point_routes import PointRoutes, PointRoutesBatch, point_routes_step
from .uris import URISBatch, URISTargetFollowing

__all__ = ["BatchEnv", "GridWorld", "DEFAULT_MAP", "BARRIER_MAP", "GymVectorBatch", "MountainCar",
           "MountainCarBatch", "PointReach", "point_reach_step", "PointRoutes", "PointRoutesBatch",
           "point_routes_step", "TabularBatchEnv", "URISBatch", "URISTargetFollowing"]
