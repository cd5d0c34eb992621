"""The Automated Monitor's sensing (3.2.1): the sensor model and simulated sensors.

``sensor_model`` holds the sensor model -- the suite S, the condition types C with their sets
V of valid expected readings -- and checks a frame of readings against a condition;
``sensors`` reads it from a job's sensors file (and re-exports the model's values);
``expectations`` says what one v_ij may be and compiles it into a check; ``geometry`` gives
the poses of named locations (derived for names no table lists) and the widths of objects;
``simulated`` reads a simulated world's true state as the sensors would, with noise and fault
hooks; ``coverage`` reports which EMT conditions are monitorable.
"""
