"""The names the corpus, the motion model and the directions file share: motion types and
Bandai styles. Standard library only, so that Blender's side validates directions with it."""

MOTION_LABELS = ("idle", "walk", "turn_left", "turn_right", "side_step", "walk_back", "sit_down", "seated",
                 "stand_up", "lie_down", "lying", "get_up")

# The styles of both Bandai datasets; "none" is the style of clips that have no style label (CMU).
STYLES = ("normal", "happy", "sad", "angry", "proud", "not-confident", "masculinity", "feminine", "childish",
          "old", "tired", "active", "musical", "giant", "chimpira", "elderly", "exhausted", "masculine",
          "youthful", "none")

# What a user may ask for: any style the model knows, or "any" to let the model choose.
REQUESTABLE_STYLES = ("any",) + tuple(s for s in STYLES if s != "none")
