# Unit tests of avol::phantom (Mapper/Core/avolPhantom.*): exact ground truth and voxelization.
avol_core_test(avolPhantomTest)
