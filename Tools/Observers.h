// What the voxeltet tool shows while it runs: a progress bar on stderr for each stage, and the
// filters' and readers' warnings and errors as one-line messages instead of VTK's dumps.
#pragma once

#include <vtkCommand.h>
#include <vtkOutputWindow.h>

#include <chrono>
#include <string>

class vtkAlgorithm;

namespace voxeltet
{
/// Draws "[stage i/n] name [#####.....]  50% phase  12 s, ~12 s left" on stderr from
/// vtkCommand::ProgressEvent. On a terminal the line is redrawn in place; otherwise a line is
/// printed every 10 %. The rest is extrapolated from the elapsed time and the fraction done,
/// shown once a stage has run 2 s and done 5 %, so that the first noisy figures stay hidden.
class ProgressBar : public vtkCommand
{
public:
  static ProgressBar* New() { return new ProgressBar; }
  void SetStage(const std::string& label) { this->Label = label; }
  void SetQuiet(bool quiet) { this->Quiet = quiet; }
  /// Observes ProgressEvent and EndEvent of the algorithm.
  void Watch(vtkAlgorithm* algorithm);
  void Execute(vtkObject* caller, unsigned long event, void* callData) override;

private:
  ProgressBar();
  void Draw(double fraction, const char* phase, bool final);

  std::string Label;
  bool Quiet = false;
  bool Terminal = false;
  int LastPercent = -1;
  std::chrono::steady_clock::time_point Start;
};

/// Replaces VTK's output window for the tool: warnings become "voxeltet: warning: ..." lines,
/// errors "voxeltet: error: ..." lines and are remembered so that the caller can fail with the
/// right exit code. The executive's "returned failure for request" dumps are dropped: the
/// failing algorithm has already said why.
class MessageWindow : public vtkOutputWindow
{
public:
  static MessageWindow* New() { return new MessageWindow; }
  vtkTypeMacro(MessageWindow, vtkOutputWindow);
  void DisplayText(const char* text) override;
  void DisplayErrorText(const char* text) override;
  void DisplayWarningText(const char* text) override;
  void DisplayGenericWarningText(const char* text) override;
  void DisplayDebugText(const char*) override {}

  bool HasError() const { return !this->FirstError.empty(); }
  const std::string& GetFirstError() const { return this->FirstError; }
  void ClearErrors() { this->FirstError.clear(); }
  /// Errors are still remembered but not printed (while probing readers).
  void SetQuietErrors(bool quiet) { this->QuietErrors = quiet; }

private:
  MessageWindow() = default;
  std::string FirstError;
  bool QuietErrors = false;
};

/// The readable part of a VTK message: drops "ERROR: In file, line N" and "vtkClass (0x..): ".
std::string CleanVTKMessage(const char* text);
} // namespace voxeltet
