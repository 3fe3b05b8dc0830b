"""The navigation environment: configuration, compiled dynamics, batching and rendering."""
