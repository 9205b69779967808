"""The pygame front end. Only this package imports pygame; it reads the core's state only."""

import os

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # before the first ``import pygame``
