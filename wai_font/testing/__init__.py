"""What tests and first runs use instead of real weights: :mod:`wai_font.testing.tiny_model`, a tiny random
Stable Diffusion saved as a diffusers folder (``python -m wai_font.testing.tiny_model DIR``)."""
