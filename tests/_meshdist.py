"""fcl's distance of two triangle meshes, the second placed in the first's frame: the truth
the engine's shortcuts are held to in several test modules."""
import fcl
import numpy as np


def mesh_distance(ma, mb, M) -> float:
    """fcl's BVH distance (mm, 0 where they touch or overlap) of trimesh ``ma`` at the origin
    and ``mb`` placed by the 4x4 ``M``."""
    objs = []
    for m, T in ((ma, np.eye(4)), (mb, np.asarray(M, float))):
        bvh = fcl.BVHModel()
        bvh.beginModel(len(m.vertices), len(m.faces))
        bvh.addSubModel(np.asarray(m.vertices, float), np.asarray(m.faces, np.int64))
        bvh.endModel()
        objs.append(fcl.CollisionObject(bvh, fcl.Transform(T[:3, :3], T[:3, 3])))
    return max(float(fcl.distance(*objs, fcl.DistanceRequest(), fcl.DistanceResult())), 0.0)
