<?xml version="1.0"?>
<package format="2">
  <name>drake_polish</name>
  <version>0.1.0</version>
  <description>Models for drake_polish: a Sawyer arm written from the paper's DH table, a
  Nano25-like wrist force/torque sensor, a 43x43x10 mm polishing tool, a pedestal, a table
  and a 400x400x3 mm polycarbonate plate.</description>
  <maintainer email="drake-polish@example.com">drake_polish</maintainer>
  <license>BSD-3-Clause</license>
</package>
