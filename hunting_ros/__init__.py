"""hunting_ros: railway wheelset hunting (seed paper) as a library, a CLI and ROS 2 nodes.

Layers (DESIGN.md section 2): ``model`` (physics), ``analysis`` (stability), ``recording``
(MCAP files) and ``ros`` (the only rclpy code). Nothing outside ``ros`` imports rclpy.
"""

__version__ = "0.1.0"
