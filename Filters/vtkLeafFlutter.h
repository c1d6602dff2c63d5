// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkLeafFlutter
 * @brief   Each leaf's own flutter in the wind, about its attach point.
 *
 * Input: vtkLeafAttacher's output (cell `LeafId`, `LeafAttachPoint`, `LeafAcross`; point
 * `Normals` if any). Output: the same leaves, shallow-copied, with every leaf turned rigidly
 * about the axis `LeafAcross` through its attach point by
 * min(1, Amplitude x WindStrength) x sin(2 pi Frequency t + phase) radians, the phase a hash
 * of `LeafId` and Seed (treeremodel::FlutterPoint, Core/LeafAttachment.h), and its normals
 * turned alike; field data (`BonePose`) passes through. The attach point stays where it is
 * and the tip moves, so the bone's pose applied afterwards keeps the leaf on its bone. The
 * turn is in the rest pose, before the bone's: put it after vtkWindAnimator and before
 * vtkSkinDeformer or vtkTreeLeafMapper (the animator answers time requests itself and
 * passes none upstream).
 *
 * Time: the pipeline's UPDATE_TIME_STEP where one is requested, else `Time`; the output's
 * DATA_TIME_STEP says which.
 *
 * @warning Leaves without `LeafId`, `LeafAttachPoint` or `LeafAcross` are refused:
 * RequestData returns 0 with an error and an empty output.
 *
 * @sa vtkLeafAttacher vtkWindAnimator vtkTreeLeafMapper
 */
#ifndef vtkLeafFlutter_h
#define vtkLeafFlutter_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class TREEREMODELFILTERS_EXPORT vtkLeafFlutter : public vtkPolyDataAlgorithm
{
public:
  static vtkLeafFlutter* New();
  vtkTypeMacro(vtkLeafFlutter, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Wind strength, as vtkWindAnimator's (0 keeps the leaves still). Default: 1.
  vtkSetClampMacro(WindStrength, double, 0.0, 100.0);
  vtkGetMacro(WindStrength, double);
  ///@}

  ///@{
  /// Flutter angle at strength 1, in radians (at most 1 radian in all). Default: 0.15.
  vtkSetClampMacro(Amplitude, double, 0.0, 1.0);
  vtkGetMacro(Amplitude, double);
  ///@}

  ///@{
  /// Flutter frequency in Hz. Default: 1.7.
  vtkSetClampMacro(Frequency, double, 0.0, 100.0);
  vtkGetMacro(Frequency, double);
  ///@}

  ///@{
  /// Seed of the per-leaf phases. Default: 2011.
  vtkSetMacro(Seed, unsigned int);
  vtkGetMacro(Seed, unsigned int);
  ///@}

  ///@{
  /// Time in seconds used when the pipeline requests none. Default: 0.
  vtkSetMacro(Time, double);
  vtkGetMacro(Time, double);
  ///@}

protected:
  vtkLeafFlutter() = default;
  ~vtkLeafFlutter() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double WindStrength = 1.0;
  double Amplitude = 0.15;
  double Frequency = 1.7;
  unsigned int Seed = 2011;
  double Time = 0.0;

private:
  vtkLeafFlutter(const vtkLeafFlutter&) = delete;
  void operator=(const vtkLeafFlutter&) = delete;
};

#endif
