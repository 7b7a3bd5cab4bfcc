<?xml version="1.0"?>
<opencv_storage>
<image_width>1242</image_width>
<image_height>375</image_height>
<camera_matrix type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    721.5377 0. 609.5593 0. 721.5377 172.854 0. 0. 1.</data></camera_matrix>
</opencv_storage>
