"""Seeded error models between the true world and what the robot reads (issue 13, ``errors``)."""
