"""Grasp types from images: the CNNs of SPEC §8 (7-type 64×64, 6-type 32×32, 48-class objects),
rendered training patches, the HoG + bag-of-words + SVM baseline, per-clip beliefs, intention
and grasp-evolution segmentation."""
