"""slumplab: granular column collapse in air and water, from the grains to the continuum.

One scene format (:mod:`slumplab.scene`), one place that decides the physics
(:mod:`slumplab.plan`), one pipeline (:mod:`slumplab.run`), one module per engine
(:mod:`slumplab.engines`), the solvers' file formats and processes (:mod:`slumplab.backends`),
run folders that are finished only when their last marker is written (:mod:`slumplab.rundir`).
"""
from .plan import Plan, dimensionless_numbers, plan_physics
from .scene import Scene, SceneError, load_scene, scene_from_dict

__all__ = ["Plan", "Scene", "SceneError", "dimensionless_numbers", "load_scene", "plan_physics",
           "scene_from_dict"]
