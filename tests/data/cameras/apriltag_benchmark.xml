<?xml version="1.0"?>
<!-- The camera of ViSP's AprilTag benchmark images (Debian visp-images-data,
     AprilTag/benchmark/640x480): px = py = 700, u0 = 320, v0 = 240, no distortion, in
     libapriltag's pixel convention (ViSP computed the benchmark's poses from libapriltag's
     corners); here in vigil's, pixel (0, 0) at the centre of the top-left pixel. -->
<conf>
  <camera>
    <px>700</px>
    <py>700</py>
    <u0>319.5</u0>
    <v0>239.5</v0>
  </camera>
</conf>
