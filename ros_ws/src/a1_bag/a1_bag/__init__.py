"""Bags: the MCAP writer and reader (no ROS imports) and the recorder and player nodes."""
