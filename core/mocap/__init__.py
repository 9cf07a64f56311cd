"""Real motion capture turned into SMPL-X training data.

bvh (read any BVH, forward kinematics), skeletons (which source joint is which SMPL-X joint),
source (Z-up metres at 30 fps, foot contacts), retarget (SMPL-X parameters from bone
directions), feet (pinned contacts, feet on the floor), labels, corpus (the cached training
set: `load_or_build_corpus()`), report (docs/CORPUS.md), contact_sheet (pictures to check).
"""
