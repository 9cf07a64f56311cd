"""Evaluation measures; motion_quality works on joint positions of any motion (mocap or generated)."""
