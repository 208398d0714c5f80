"""Predicted objects as a translucent ``visualization_msgs/MarkerArray`` for RViz/Foxglove,
drawn like the thesis's transparent predictions in Fig. 5.2 and Fig. 5.7."""

from __future__ import annotations

from pushlearn_models.conversions import yaw_to_quaternion
from pushlearn_models.core.state import SHAPE_SPHERE, WorldState

# Colours (r, g, b) by object name; anything else is grey.
COLOURS = {
    "actuator": (0.1, 0.1, 0.1),
    "blue": (0.1, 0.3, 0.9),
    "red": (0.9, 0.15, 0.1),
}
DEFAULT_COLOUR = (0.6, 0.6, 0.6)
NAMESPACE = "prediction"


def prediction_markers(world: WorldState, alpha: float = 0.4, frame_id: str = "world",
                       height: float = 0.1):
    """One marker per object of ``world`` (a predicted world state), ``alpha`` opaque.
    Spheres use the radius in ``scale[0]``; boxes their full extents, ``height`` tall when
    the z extent is unknown."""
    from visualization_msgs.msg import Marker, MarkerArray

    array = MarkerArray()
    for obj in world.objects:
        marker = Marker()
        marker.header.frame_id = frame_id
        marker.ns = NAMESPACE
        marker.id = int(obj.id)
        marker.action = Marker.ADD
        marker.pose.position.x = float(obj.x)
        marker.pose.position.y = float(obj.y)
        q = yaw_to_quaternion(obj.yaw)
        (marker.pose.orientation.x, marker.pose.orientation.y,
         marker.pose.orientation.z, marker.pose.orientation.w) = q
        if obj.shape == SHAPE_SPHERE:
            marker.type = Marker.SPHERE
            diameter = 2.0 * float(obj.scale[0])
            marker.scale.x = marker.scale.y = marker.scale.z = diameter
            marker.pose.position.z = float(obj.scale[0])
        else:
            marker.type = Marker.CUBE
            marker.scale.x, marker.scale.y = float(obj.scale[0]), float(obj.scale[1])
            marker.scale.z = float(obj.scale[2]) if obj.scale[2] > 0 else height
            marker.pose.position.z = marker.scale.z / 2.0
        r, g, b = COLOURS.get(obj.name, DEFAULT_COLOUR)
        marker.color.r, marker.color.g, marker.color.b = r, g, b
        marker.color.a = float(alpha)
        array.markers.append(marker)
    return array
