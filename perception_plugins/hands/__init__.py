"""Hands: kinematic hand model, generated poses, skeleton grasp classifier, skin-colour
localisation and tracking, trajectory action features (SPEC §8)."""
