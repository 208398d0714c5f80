"""The scene as visualization_msgs/MarkerArray (boxes and spheres) for RViz and Foxglove."""

from __future__ import annotations

from visualization_msgs.msg import Marker, MarkerArray

from .conversions import WORLD_FRAME, stamp_from_seconds
from .physics import ObjectSpec, WorldSnapshot

MARKER_NAMESPACE = "objects"


def _marker(spec: ObjectSpec, frame_id: str) -> Marker:
    marker = Marker(ns=MARKER_NAMESPACE, id=spec.id, action=Marker.ADD, text=spec.name)
    marker.header.frame_id = frame_id
    if spec.shape == "sphere":
        marker.type = Marker.SPHERE
        diameter = 2.0 * spec.size[0]
        marker.scale.x = marker.scale.y = marker.scale.z = diameter
    else:
        marker.type = Marker.CUBE
        marker.scale.x, marker.scale.y, marker.scale.z = spec.size
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = spec.color
    return marker


class SceneMarkers:
    """One marker per object (id = object id, namespace ``objects``), posed per snapshot."""

    def __init__(self, objects: tuple[ObjectSpec, ...], frame_id: str = WORLD_FRAME):
        self.message = MarkerArray(markers=[_marker(spec, frame_id) for spec in objects])

    def build(self, snapshot: WorldSnapshot) -> MarkerArray:
        stamp = stamp_from_seconds(snapshot.time)
        for marker, row in zip(self.message.markers, snapshot.state[:, :7].tolist(),
                               strict=True):
            marker.header.stamp = stamp
            position, orientation = marker.pose.position, marker.pose.orientation
            (position.x, position.y, position.z,
             orientation.x, orientation.y, orientation.z, orientation.w) = row
        return self.message
