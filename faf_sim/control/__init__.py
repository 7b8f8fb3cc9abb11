"""Control: whole-body IK (mink) and the action spaces."""
