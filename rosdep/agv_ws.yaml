# Workspace rosdep keys for what focal's apt and the rosdistro keys cannot give (docs/DEPLOYMENT.md,
# step 2): py_trees 2.x (focal's python3-py-trees is 0.6) and OpenCV >= 4.7 with cv2.aruco's
# ArucoDetector/CharucoBoard API (focal's python3-opencv is 4.2). Versions = requirements.txt (the pins the code is tested with).
# Register once per machine:
#   echo "yaml file://$PWD/rosdep/agv_ws.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-agv_ws.list
#   rosdep update
agv_ws_py_trees_pip:
  ubuntu:
    pip:
      packages: [py-trees==2.2.3]
  debian:
    pip:
      packages: [py-trees==2.2.3]
agv_ws_opencv_pip:
  ubuntu:
    pip:
      packages: [opencv-python-headless==4.10.0.84]
  debian:
    pip:
      packages: [opencv-python-headless==4.10.0.84]
