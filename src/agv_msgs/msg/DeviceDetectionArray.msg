# All devices seen in one image; empty when none (INTERFACES.md).
Header header                # stamp = image stamp; frame_id = observer's base_link
DeviceDetection[] detections
