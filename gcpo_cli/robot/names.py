"""How ANYmal's legs, joints, feet and links are named, and in which order arrays hold them.

Below both the description and the kinematics, which each read these orders.
"""

LEG_NAMES = ("LF", "RF", "LH", "RH")
JOINT_KINDS = ("HAA", "HFE", "KFE")
JOINT_NAMES = tuple(f"{leg}_{kind}" for leg in LEG_NAMES for kind in JOINT_KINDS)
FOOT_NAMES = tuple(f"{leg}_FOOT" for leg in LEG_NAMES)
LINK_KINDS = ("hip", "thigh", "shank")
# Scale-factor order: the base, then hip, thigh, shank of LF, RF, LH, RH.
LINK_NAMES = ("base",) + tuple(f"{leg}_{kind}" for leg in LEG_NAMES for kind in LINK_KINDS)
N_LINKS = len(LINK_NAMES)
