"""One filled instance of every push_msgs type, for cross-process round-trip tests."""
from geometry_msgs.msg import Point, Vector3
from push_msgs.msg import ObjectState, PlannerStatus, PushCommand, PushResult
from push_msgs.srv import GetGroundTruth, ResetEpisode


def sample_messages() -> dict:
    cmd = PushCommand(id=7, speed=0.05)
    cmd.header.frame_id = 'table'
    cmd.header.stamp.sec, cmd.header.stamp.nanosec = 12, 345
    cmd.start = Point(x=0.1, y=-0.2, z=0.0)
    cmd.end = Point(x=0.15, y=-0.18, z=0.0)

    res = PushResult(id=7, status=PushResult.REJECTED, reason='start point inside the object',
                     duration=1.25)
    res.start, res.end = cmd.start, cmd.end
    res.mask_stamp.sec = 13

    state = ObjectState(valid=True, blob_count=1, vcom_u=120.5, vcom_v=99.25, area=0.0042)
    state.vcom = Point(x=0.01, y=0.02, z=0.0)
    state.contour = [Point(x=0.0, y=0.0), Point(x=0.05, y=0.0), Point(x=0.05, y=0.04)]
    state.normals = [Vector3(x=0.0, y=-1.0), Vector3(x=1.0, y=0.0), Vector3(x=0.0, y=1.0)]

    status = PlannerStatus(goal_id=3, stage=PlannerStatus.STAGE_ORIENT,
                           outcome=PlannerStatus.OUTCOME_NONE, reason='', step=4, total_steps=9,
                           position_error=0.031, orientation_error=0.4, orientation_ambiguous=False)
    status.goal.x, status.goal.y, status.goal.theta = 0.1, 0.05, 1.2
    return {'PushCommand': cmd, 'PushResult': res, 'ObjectState': state, 'PlannerStatus': status}


def sample_reset_request() -> ResetEpisode.Request:
    return ResetEpisode.Request(object_name='l_block', x=0.05, y=-0.02, yaw=0.7, use_pcom=True,
                                pcom=[0.01, -0.005], randomize=True, seed=42)


def ground_truth_response() -> GetGroundTruth.Response:
    res = GetGroundTruth.Response(success=True, object_name='l_block')
    res.pose.position.x, res.pose.orientation.w = 0.05, 1.0
    res.pcom.x, res.centroid.y = 0.06, -0.01
    return res
