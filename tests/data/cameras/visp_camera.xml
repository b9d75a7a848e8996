<?xml version="1.0"?>
<root>
  <!-- A camera file in the layout vpXmlParserCamera reads and writes: two cameras,
       the first calibrated with and without distortion. -->
  <camera>
    <name>Camera</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>600.29</px>
      <py>599.71</py>
      <u0>319.64</u0>
      <v0>241.32</v0>
    </model>
    <model>
      <type>perspectiveProjWithDistortion</type>
      <px>598.61</px>
      <py>598.07</py>
      <u0>320.14</u0>
      <v0>241.07</v0>
      <kud>-0.0526</kud>
      <kdu>0.0531</kdu>
    </model>
  </camera>
  <camera>
    <name>head</name>
    <image_width>320</image_width>
    <image_height>240</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>207.85</px>
      <py>207.85</py>
      <u0>159.5</u0>
      <v0>119.5</v0>
    </model>
  </camera>
</root>
