"""RViz / Foxglove markers of a plan: footsteps, support polygon, CoM and ZMP paths."""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, Vector3
from mpc_walking.core.geometry import SupportRectangle
from mpc_walking.core.planning.walk_plan import WalkPlan
from mpc_walking.core.walk_types import Footstep, Side
from mpc_walking.ros.conversions import yaw_quaternion
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

_COLOURS = {
    Side.LEFT: ColorRGBA(r=0.2, g=0.4, b=1.0, a=0.8),
    Side.RIGHT: ColorRGBA(r=1.0, g=0.3, b=0.2, a=0.8),
    'support': ColorRGBA(r=0.1, g=0.8, b=0.1, a=1.0),
    'com': ColorRGBA(r=0.1, g=0.1, b=0.1, a=1.0),
    'zmp': ColorRGBA(r=0.0, g=0.6, b=0.0, a=1.0),
}
_SOLE_THICKNESS = 0.004


def _foot_marker(header: Header, marker_id: int, foot: Footstep, length: float,
                 width: float) -> Marker:
    pose = Pose()
    pose.position = Point(x=foot.x, y=foot.y, z=_SOLE_THICKNESS / 2.0)
    pose.orientation = yaw_quaternion(foot.yaw)
    return Marker(header=header, ns='footsteps', id=marker_id, type=Marker.CUBE,
                  action=Marker.ADD, pose=pose,
                  scale=Vector3(x=length, y=width, z=_SOLE_THICKNESS),
                  color=_COLOURS[foot.side])


def _polygon_marker(header: Header, rect: SupportRectangle) -> Marker:
    c, s = math.cos(rect.yaw), math.sin(rect.yaw)
    corners = []
    for along, across in ((1, 1), (-1, 1), (-1, -1), (1, -1), (1, 1)):
        dx, dy = along * rect.half_length, across * rect.half_width
        corners.append(Point(x=rect.x + c * dx - s * dy, y=rect.y + s * dx + c * dy, z=0.005))
    return Marker(header=header, ns='support_polygon', id=0, type=Marker.LINE_STRIP,
                  action=Marker.ADD, pose=Pose(), scale=Vector3(x=0.003),
                  color=_COLOURS['support'], points=corners)


def _path_marker(header: Header, ns: str, xy: list[tuple[float, float]], z: float) -> Marker:
    return Marker(header=header, ns=ns, id=0, type=Marker.LINE_STRIP, action=Marker.ADD,
                  pose=Pose(), scale=Vector3(x=0.004), color=_COLOURS[ns],
                  points=[Point(x=float(x), y=float(y), z=z) for x, y in xy])


def markers_msg(plan: WalkPlan, stamp: Time, frame: str, foot_length: float,
                foot_width: float, com_height: float) -> MarkerArray:
    """
    Return the markers of a plan; the first marker clears the previous cycle's.

    :param plan: the plan.
    :param stamp: the cycle's time.
    :param frame: the world frame id.
    :param foot_length: drawn foot length [m].
    :param foot_width: drawn foot width [m].
    :param com_height: z of the drawn CoM path [m].
    :return: the marker array.
    """
    header = Header(stamp=stamp, frame_id=frame)
    markers = [Marker(header=header, action=Marker.DELETEALL)]
    feet = [plan.support_foot, plan.swing_foot, *plan.footsteps]
    for i, foot in enumerate(feet):
        markers.append(_foot_marker(header, i, foot, foot_length, foot_width))
    markers.append(_polygon_marker(header, plan.support_polygon))
    markers.append(_path_marker(header, 'com', [tuple(p) for p in plan.com_position],
                                com_height))
    markers.append(_path_marker(header, 'zmp', [tuple(p) for p in plan.zmp], 0.006))
    return MarkerArray(markers=markers)
