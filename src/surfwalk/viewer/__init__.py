"""The viewer: the only package that imports moderngl or glfw.

Importing ``surfwalk.viewer`` itself imports neither (so it works on a machine with no OpenGL);
the submodules do: ``gl`` (contexts, the one matrix upload helper), ``renderer`` (terrain, sphere,
ghost, trail, crowd), ``terrain_mesh`` (chunks, frustum culling, level of detail), ``meshes``
(sphere, heading mark and trail buffers), ``frames`` (offscreen PNG frames and a GIF of a drive).
"""
