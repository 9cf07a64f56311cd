"""Jobs the Blender add-on hands to the core runtime: the directions format (shared by both
sides, standard library only), the job folder layout and the worker process."""
