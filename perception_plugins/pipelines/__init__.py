"""Perception pipelines registered as plugins: ``lab`` (video → Triplet stream) and ``web``
(video clip → VisualSentence)."""
