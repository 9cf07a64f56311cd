"""Pictures for people: top-down views of rooms, navmeshes, paths and walkability maps."""
