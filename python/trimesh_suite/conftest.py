"""trimesh's own ray tests with raysift's intersector swapped in: every place trimesh
(and its tests) construct trimesh.ray.ray_pyembree.RayMeshIntersector gets
raysift.trimesh.RayMeshIntersector instead (meshes built with use_embree=True, and the
tests that name the class)."""
import trimesh.ray.ray_pyembree as ray_pyembree

import raysift.trimesh

ray_pyembree.RayMeshIntersector = raysift.trimesh.RayMeshIntersector
