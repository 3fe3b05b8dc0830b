"""Controllers that choose actions from observations: scripted ones here, learned ones later."""
