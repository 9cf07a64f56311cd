"""Signed distance fields of scene objects: grids, their cache and fast sampling."""
from core.geometry.sdf_backends import BACKENDS, signed_distance, signed_distance_grid
from core.geometry.sdf_build import (DEFAULT_BACKEND, DEFAULT_MARGIN, DEFAULT_RESOLUTION, cached_sdf_grid,
                                     compute_sdf_grid, object_sdf_grid)
from core.geometry.sdf_grid import SDFGrid

__all__ = ["BACKENDS", "DEFAULT_BACKEND", "DEFAULT_MARGIN", "DEFAULT_RESOLUTION", "SDFGrid", "cached_sdf_grid",
           "compute_sdf_grid", "object_sdf_grid", "signed_distance", "signed_distance_grid"]
