"""The simulated robot's camera (no ROS): its intrinsics and its image of a pybullet world,
drawn by the fast raster renderer (autocharge.sim.raster) or pybullet's TinyRenderer, with
lens blur and sensor noise. Used by autocharge.sim.world."""
import math

import cv2
import numpy as np
import pybullet as p

from autocharge import geometry
from autocharge.config import ConfigError
from autocharge.perception import tag_image
from autocharge.sim import raster

# one light for both renderers: direction towards it (world), ambient and diffuse shares
LIGHT_DIRECTION = (-1.0, 0.3, 1.0)
LIGHT_AMBIENT, LIGHT_DIFFUSE = 0.6, 0.4


def camera_matrix(width, height, horizontal_fov, renderer="pybullet"):
    """3x3 intrinsics K [px] of the rendered image for this camera.

    Square pixels: fx = fy = (w / 2) / tan(hfov / 2). Principal point: the fast renderer's is
    the image centre in OpenCV's convention, ((w - 1) / 2, (h - 1) / 2); TinyRenderer's is where
    it renders it, measured (test/sim/test_camera.py): cx = w / 2, cy = h / 2 - 1.
    """
    if renderer == "fast":
        return raster.camera_matrix(width, height, horizontal_fov)
    f = (width / 2.0) / math.tan(horizontal_fov / 2.0)
    return np.array([[f, 0.0, width / 2.0], [0.0, f, height / 2.0 - 1.0], [0.0, 0.0, 1.0]])


def vertical_fov(width, height, horizontal_fov):
    """Vertical field of view [rad] of the same pinhole (pybullet's FOV argument is vertical)."""
    return 2.0 * math.atan(math.tan(horizontal_fov / 2.0) * height / width)


class WorldCamera:
    """The camera of a pybullet world: ``render(T_world_optical)`` is its image.

    ``cfg``: WorldConfig (camera_*); ``client``: the pybullet client; ``robot``: the robot's
    body (the camera sees none of it); ``pictures``: {tag mesh path: (dictionary, id, size
    [m])} of the meshes the world wrote (the fast renderer draws them as exact pictures);
    ``rng``: numpy Generator of the noise.
    """

    def __init__(self, cfg, client, robot, pictures, rng):
        self.cfg, self._client, self.robot, self._pictures, self._rng = (
            cfg, client, robot, pictures, rng)
        w, h = cfg.camera_width, cfg.camera_height
        self.K = camera_matrix(w, h, cfg.camera_horizontal_fov, cfg.camera_renderer)
        self._camera = None
        if cfg.camera_renderer == "fast":
            self._camera = raster.FastCamera(w, h, cfg.camera_horizontal_fov, cfg.camera_near_clip,
                                             cfg.camera_far_clip, cfg.camera_supersampling)
            self._solids, self._bodies = None, 0
        self._proj = p.computeProjectionMatrixFOV(
            math.degrees(vertical_fov(w, h, cfg.camera_horizontal_fov)), w / float(h),
            cfg.camera_near_clip, cfg.camera_far_clip, physicsClientId=client)

    def _scene_solids(self):
        """Every visual shape of every body but the robot (its camera sees none of it) as
        raster solids: boxes, and the tag meshes the world wrote as exact pictures. The bodies
        are fixed, so this runs once. Other shapes are refused: the pybullet renderer draws
        them."""
        c, light = self._client, (LIGHT_DIRECTION, LIGHT_AMBIENT, LIGHT_DIFFUSE)
        solids = []
        for body in range(p.getNumBodies(physicsClientId=c)):
            body = p.getBodyUniqueId(body, physicsClientId=c)
            if body == self.robot:
                continue
            for shape in p.getVisualShapeData(body, physicsClientId=c):
                link, kind, dims, mesh = shape[1], shape[2], shape[3], shape[4].decode()
                T = self._body_link_frame(body, link) @ geometry.transform(shape[5], shape[6])
                name = "%s:%d" % (p.getBodyInfo(body, physicsClientId=c)[1].decode(), link)
                if kind == p.GEOM_BOX:
                    solids.append(raster.box_solid(T, dims, shape[7], light, name))
                elif kind == p.GEOM_MESH and mesh in self._pictures:
                    dictionary, marker_id, size = self._pictures[mesh]
                    solids.append(raster.picture_solid(
                        T, tag_image.tag_cells(dictionary, marker_id),
                        tag_image.physical_size(size, dictionary), shape[7], (0.0, 0.0, 0.0),
                        light, name))
                else:
                    raise ConfigError("camera_renderer fast draws boxes and tag pictures; %s has "
                                      "a shape of type %d (%s): use camera_renderer pybullet"
                                      % (name, kind, mesh or "-"))
        return solids

    def _body_link_frame(self, body, link):
        """T_world_link (4x4) of a body's URDF link frame (-1: the base)."""
        c = self._client
        if link == -1:
            pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=c)
            dyn = p.getDynamicsInfo(body, -1, physicsClientId=c)
            return geometry.transform(pos, orn) @ geometry.invert(geometry.transform(dyn[3], dyn[4]))
        s = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=c)
        return geometry.transform(s[4], s[5])

    def render(self, camera_pose):
        """RGB uint8 image (H, W, 3) from ``camera_pose`` (T_world_optical 4x4), with the
        configured lens blur and gaussian noise (Gazebo's meaning: stddev on the 0..1 scale,
        per channel)."""
        cfg = self.cfg
        if self._camera is not None:
            bodies = p.getNumBodies(physicsClientId=self._client)
            if bodies != self._bodies:
                self._solids, self._bodies = self._scene_solids(), bodies
            rgb = self._camera.render(self._solids, camera_pose)
        else:
            rgb = self._render_pybullet(camera_pose)
        if cfg.camera_blur_sigma > 0.0:
            rgb = cv2.GaussianBlur(rgb, (0, 0), cfg.camera_blur_sigma)
        if cfg.camera_noise_stddev > 0.0:
            noise = self._rng.standard_normal(rgb.shape, dtype=np.float32)
            noisy = rgb + noise * np.float32(255.0 * cfg.camera_noise_stddev) + np.float32(0.5)
            rgb = np.clip(noisy, 0, 255).astype(np.uint8)
        return rgb

    def _render_pybullet(self, camera_pose):
        """TinyRenderer's image (H, W, 3) uint8 from ``camera_pose``: the reference renderer."""
        cfg = self.cfg
        # OpenGL camera looks along -z with y up: optical frame times diag(1, -1, -1)
        t_world_gl = camera_pose @ np.diag([1.0, -1.0, -1.0, 1.0])
        view = geometry.invert(t_world_gl).T.flatten()  # column-major for pybullet
        _, _, rgba, _, _ = p.getCameraImage(
            cfg.camera_width, cfg.camera_height, viewMatrix=view, projectionMatrix=self._proj,
            renderer=p.ER_TINY_RENDERER, shadow=0, flags=p.ER_NO_SEGMENTATION_MASK,
            lightDirection=list(LIGHT_DIRECTION), lightAmbientCoeff=LIGHT_AMBIENT,
            lightDiffuseCoeff=LIGHT_DIFFUSE, lightSpecularCoeff=0.0, physicsClientId=self._client)
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(cfg.camera_height, cfg.camera_width, 4)
        return cv2.cvtColor(rgba, cv2.COLOR_RGBA2RGB)  # whole buffer at once: contiguous, fast
