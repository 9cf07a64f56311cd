"""Pure-Python core of the DIMOS Director: scenes, navigation, SDFs, the SMPL-X body,
mocap, the motion-primitive model, policies and the job director. Never imports bpy."""
