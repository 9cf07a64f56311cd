"""The motion-primitive model: a CVAE that continues SMPL-X body motion 10 frames at a time.

    from core.motion import MotionPrimitiveModel, SeedFrames
    model = MotionPrimitiveModel.load()
    motion = model.rollout(model.example_seed("walk"), "walk", n_primitives=30)

See docs/MOTION.md for the method, the choices and the measured quality.
"""
from core.motion.generator import ANY, DEFAULT_WEIGHTS, FPS, GeneratedMotion, MotionPrimitiveModel, SeedFrames

__all__ = ["ANY", "DEFAULT_WEIGHTS", "FPS", "GeneratedMotion", "MotionPrimitiveModel", "SeedFrames"]
