# All landmark fixes from one image; empty when none (INTERFACES.md).
Header header                # stamp = image stamp; frame_id = "map"
LandmarkObservation[] observations
