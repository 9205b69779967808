"""Pure simulation logic (thesis §4.2). Nothing in this package imports pygame."""
