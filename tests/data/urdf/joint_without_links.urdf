<?xml version="1.0"?>
<!-- Defect: a revolute joint with no parent, child, axis or limits. -->
<robot name="x"><joint name="j" type="revolute"/></robot>
