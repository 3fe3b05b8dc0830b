"""Search structures the planners share: a binary heap, grid cells, the visibility graph."""
