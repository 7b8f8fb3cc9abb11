"""Forward kinematics straight from a URDF file, independent of the MJCF (test reference)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


class UrdfChain:
    """Joints of a URDF indexed by child link; `T_root_link` composes them."""

    def __init__(self, path: str):
        root = ET.parse(path).getroot()
        self.joints = {}
        for joint in root.findall("joint"):
            origin = joint.find("origin")
            xyz = np.zeros(3)
            rpy = np.zeros(3)
            if origin is not None:
                xyz = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()])
                rpy = np.array([float(v) for v in origin.get("rpy", "0 0 0").split()])
            axis_el = joint.find("axis")
            axis = np.array([1.0, 0, 0])
            if axis_el is not None:
                axis = np.array([float(v) for v in axis_el.get("xyz").split()])
            limit = joint.find("limit")
            self.joints[joint.find("child").get("link")] = {
                "name": joint.get("name"),
                "type": joint.get("type"),
                "parent": joint.find("parent").get("link"),
                "xyz": xyz,
                "rpy": rpy,
                "axis": axis,
                "lower": None if limit is None else float(limit.get("lower", "nan")),
                "upper": None if limit is None else float(limit.get("upper", "nan")),
                "velocity": None if limit is None else float(limit.get("velocity", "nan")),
            }

    def joint(self, name: str) -> dict:
        for j in self.joints.values():
            if j["name"] == name:
                return j
        raise KeyError(name)

    def T_root_link(self, link: str, q: dict[str, float]) -> np.ndarray:
        """4x4 pose of `link` in the chain's root frame for joint values `q` [m, rad]."""
        chain = []
        while link in self.joints:
            chain.append(self.joints[link])
            link = self.joints[link]["parent"]
        T = np.eye(4)
        for j in reversed(chain):
            step = np.eye(4)
            step[:3, :3] = _rpy_matrix(j["rpy"])
            step[:3, 3] = j["xyz"]
            motion = np.eye(4)
            value = q.get(j["name"], 0.0)
            if j["type"] in ("revolute", "continuous"):
                motion[:3, :3] = _axis_angle(j["axis"], value)
            elif j["type"] == "prismatic":
                motion[:3, 3] = j["axis"] / np.linalg.norm(j["axis"]) * value
            T = T @ step @ motion
        return T
