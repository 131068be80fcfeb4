"""Exports of drives to other tools' formats: ``gltf`` (binary glTF 2.0, ``drive.glb``)."""
