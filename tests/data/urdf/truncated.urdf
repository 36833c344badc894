<?xml version="1.0"?>
<!-- Defect: the document ends inside the robot element. -->
<robot name="x"><link name="a"/>
